#pragma once
// Readers of a run config's `model:` section (configs/train/nerp.yaml, collision.yaml): the
// architecture of each network, read by one function whether a run is trained
// (train/core_train_config.cpp, train/collision_train_config.cpp) or a trained net is loaded
// (plan/model_bundle.cpp), so that loading never parses the training settings.
#include "core/config.h"
#include "nn/collision_net.h"
#include "nn/nerp_model.h"

namespace nerp::nn {

// model: the `model` section. Keys as NerpNetConfig's fields (hidden, selector_hidden,
// delta_hidden, goal_hidden, delta_dropout, coordinate_scale, relative_delta,
// storage_delta_weight, delta_best_of, occupancy_features, size_features); absent keys keep the
// defaults.
// Throws nerp::Error "<file>: model.<key>: ..." for a bad value or an empty delta_hidden.
NerpNetConfig read_nerp_net_config(const Config& model);

// model: the `model` section. Keys as CollisionNetConfig's fields plus num_points, the points
// per input the net was trained with (128 when absent), returned through num_points when
// given. Throws nerp::Error "<file>: model.<key>: ..." for a bad value or an empty layer list.
CollisionNetConfig read_collision_net_config(const Config& model, int* num_points = nullptr);

}  // namespace nerp::nn
