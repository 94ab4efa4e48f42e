base: &b {lr: 0.1, batch: 8}
optim: *b
train: *b
