// Fuzz target: the YAML config loader (core/config.h) with overrides. The input is a YAML
// document, then optionally a line "%%" and key.sub=value overrides, one per line. Everything a
// config reader does runs: parse, overrides, typed getters with ranges, sections, unknown keys,
// dump. Any input may be refused with nerp::Error; nothing may crash, hang or grow without bound
// (alias bombs are refused by size, core/yaml_tree.h).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/config.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find("\n%%\n");
  const std::string yaml = input.substr(0, split);
  try {
    nerp::Config c = nerp::Config::parse(yaml, "fuzz.yaml");
    if (split != std::string::npos) {
      std::istringstream lines(input.substr(split + 4));
      std::string line;
      while (std::getline(lines, line)) c.apply_override(line);
    }
    (void)c.get_int("train.batch", 64, 1, 4096);
    (void)c.get_double("optim.lr", 0.01, 0, 10);
    (void)c.get_string("task", "core", {"core", "collision"});
    (void)c.get_int_list("model.dims", {1, 2}, 0, 1000);
    (void)c.get_bool("train.augment_yaw", true);
    (void)c.section("model").get_double("dropout", 0.5, 0, 1);
    (void)c.dump();
    c.check_unknown_keys();
  } catch (const nerp::Error&) {
  }
  return 0;
}
