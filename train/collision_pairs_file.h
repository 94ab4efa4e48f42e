#pragma once
// RUN/pairs.safetensors: a run's collision pairs, so that resume and validation never depend on
// generating them again. It holds the pairs and the references of their clouds, not the clouds
// themselves (those are re-read from the dataset, which is checked to be the same one):
//   <split>.cloud_refs   (C, 3) I64   dataset row, observation, instance id
//   <split>.pairs        (N, 3) I32   moved cloud, other cloud, kind (0 near, 1 far, 2 deep)
//   <split>.translation  (N, 3) F32   added to the moved cloud (m)
//   <split>.distance     (N)    F32   true signed distance (m)
//   <split>.collides     (N)    U8    label
// for <split> = train and val, and metadata: format, nerp_version, points, dataset directory and
// fingerprint, the sampling parameters and seed (describe()), generation statistics.
#include <string>

#include "train/collision_pairs.h"

namespace nerp::train {

// SHA-256 of dir/manifest.json (which lists every shard's checksum): identifies a dataset.
std::string dataset_fingerprint(const std::string& dir);

inline constexpr const char* kPairsFormat = "nerp-collision-pairs-1";
// requires: data.params as describe() made them.
void save_pairs(const std::string& path, const CollisionData& data);
// Reads `path` and re-reads the referenced clouds from `dataset_dir`.
//   throws: nerp::Error naming `path` when it is not a pairs file or is damaged, and naming the
//           dataset when its fingerprint differs from the one the pairs were made from.
CollisionData load_pairs(const std::string& path, const std::string& dataset_dir,
                         bool show_progress = true);

}  // namespace nerp::train
