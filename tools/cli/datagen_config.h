#pragma once
// Reading a datagen config for the datagen and bench datagen subcommands: the file, then the
// command-line overrides, then every key checked (unknown keys are errors) before any work.
#include <string>
#include <vector>

#include "core/config.h"
#include "sim/datagen_params.h"

namespace nerp::cli {

// path empty: built-in defaults. overrides: "key.sub=value" (applied in order, after the file).
//   throws: nerp::Error naming the file and key of the first problem.
sim::DatagenParams load_datagen_config(const std::string& path,
                                       const std::vector<std::string>& overrides,
                                       Config* resolved = nullptr);

}  // namespace nerp::cli
