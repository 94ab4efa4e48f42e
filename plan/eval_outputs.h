#pragma once
// The results files of an evaluation folder (docs/design.md §12.5): results.json, results.csv,
// results.md with its preamble, results.png. Internal to plan/eval_harness.cpp.
#include <string>
#include <vector>

#include "plan/eval_config.h"
#include "plan/eval_harness.h"
#include "plan/eval_record.h"
#include "sim/dataset_manifest.h"

namespace nerp::plan::detail {

// Writes the results of rep.summary over `records` into out_dir, with eval.json's metadata
// (sets with their manifests and the problems of each, `jobs`) inside results.json.
// requires: manifests and problems in the order of c.problem_sets, each problems[s] non-empty.
void write_eval_outputs(const EvalConfig& c, const EvalReport& rep,
                        const std::vector<sim::DatasetManifest>& manifests,
                        const std::vector<std::vector<EvalProblem>>& problems,
                        const std::vector<EpisodeRecord>& records, int jobs,
                        const std::string& out_dir);

}  // namespace nerp::plan::detail
