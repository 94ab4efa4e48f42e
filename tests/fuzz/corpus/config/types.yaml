task: other
train: {batch: 99999, augment_yaw: maybe}
model: {dims: [-1, a], dropout: .inf}
