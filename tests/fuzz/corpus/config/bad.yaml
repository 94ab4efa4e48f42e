train:
  batch: [1, 2
  lr: .nan
%%
train.=3
=
model.dims.x=1
