task: core
model:
  dims: [1, 2, 3]
  dropout: 0.5
train:
  batch: 32
  augment_yaw: true
optim: {lr: 0.01}
%%
train.batch=16
model.dims=[4, 5]
