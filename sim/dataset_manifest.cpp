#include "sim/dataset_manifest.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp::sim {

using nlohmann::json;

std::int64_t DatasetManifest::written() const {
  std::int64_t n = 0;
  for (const auto& s : shards) n += s.written;
  return n;
}
std::int64_t DatasetManifest::skipped() const {
  std::int64_t n = 0;
  for (const auto& s : shards) n += s.skipped;
  return n;
}
std::int64_t DatasetManifest::successes() const {
  std::int64_t n = 0;
  for (const auto& s : shards) n += s.successes;
  return n;
}

std::string DatasetManifest::to_json() const {
  json j;
  j["format"] = format;
  j["nerp_version"] = nerp_version;
  j["seed"] = seed;
  j["complete"] = complete;
  j["counts"] = {{"problems_requested", problems_requested},
                 {"problems_written", written()},
                 {"problems_skipped", skipped()},
                 {"expert_successes", successes()},
                 {"shards", num_shards},
                 {"shards_written", static_cast<std::int64_t>(shards.size())}};
  j["layout"] = {{"problems_per_shard", problems_per_shard},
                 {"points_per_object", points_per_object},
                 {"num_objects", num_objects},
                 {"camera",
                  {{"width", camera.width},
                   {"height", camera.height},
                   {"fx", camera.fx},
                   {"fy", camera.fy},
                   {"cx", camera.cx},
                   {"cy", camera.cy}}}};
  json sh = json::array();
  for (const ShardEntry& s : shards)
    sh.push_back({{"file", s.file},
                  {"shard", s.shard},
                  {"problems", {s.first_problem, s.end_problem}},
                  {"written", s.written},
                  {"skipped", s.skipped},
                  {"successes", s.successes},
                  {"bytes", s.bytes},
                  {"sha256", s.sha256}});
  j["shards"] = sh;
  j["config"] = config;
  return j.dump(2) + "\n";
}

DatasetManifest DatasetManifest::from_json(const std::string& text, const std::string& path) {
  try {
    const json j = json::parse(text);
    DatasetManifest m;
    m.format = j.at("format").get<std::string>();
    m.nerp_version = j.at("nerp_version").get<std::string>();
    m.seed = j.at("seed").get<std::uint64_t>();
    m.complete = j.at("complete").get<bool>();
    m.config = j.at("config").get<std::string>();
    const json& c = j.at("counts");
    m.problems_requested = c.at("problems_requested").get<std::int64_t>();
    m.num_shards = c.at("shards").get<std::int64_t>();
    const json& l = j.at("layout");
    m.problems_per_shard = l.at("problems_per_shard").get<std::int64_t>();
    m.points_per_object = l.at("points_per_object").get<int>();
    m.num_objects = l.at("num_objects").get<int>();
    const json& k = l.at("camera");
    m.camera.width = k.at("width").get<int>();
    m.camera.height = k.at("height").get<int>();
    m.camera.fx = k.at("fx").get<double>();
    m.camera.fy = k.at("fy").get<double>();
    m.camera.cx = k.at("cx").get<double>();
    m.camera.cy = k.at("cy").get<double>();
    for (const json& s : j.at("shards")) {
      ShardEntry e;
      e.file = s.at("file").get<std::string>();
      e.shard = s.at("shard").get<std::int64_t>();
      e.first_problem = s.at("problems").at(0).get<std::int64_t>();
      e.end_problem = s.at("problems").at(1).get<std::int64_t>();
      e.written = s.at("written").get<std::int64_t>();
      e.skipped = s.at("skipped").get<std::int64_t>();
      e.successes = s.at("successes").get<std::int64_t>();
      e.bytes = s.at("bytes").get<std::int64_t>();
      e.sha256 = s.at("sha256").get<std::string>();
      m.shards.push_back(e);
    }
    return m;
  } catch (const json::exception& e) {
    throw Error(path + ": not a valid nerp dataset manifest: " + e.what());
  }
}

DatasetManifest DatasetManifest::load(const std::string& path) {
  return from_json(read_file(path), path);
}

}  // namespace nerp::sim
