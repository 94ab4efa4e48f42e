#pragma once
// The one message for a struct field out of its range, shared by the validate() functions of
// config structs (sim::IkOptions, plan::GraspParams, plan::PandaExecutorParams): the same words
// as Config's readers ("expected a value in [lo, hi], got v"), with the section prefix the
// reader passes ("plan.yaml: panda.ik.") or the struct's default one ("ik.").
#include <limits>
#include <string>
#include <string_view>

namespace nerp {

// Throws nerp::Error "<prefix><name>: expected <expected>, got <got>" unless `ok`. Callers
// phrase `ok` so that NaN fails it (v >= lo && v <= hi, not !(v < lo)).
void require_field(bool ok, const std::string& prefix, std::string_view name, double got,
                   std::string_view expected);

// require_field for the inclusive range [lo, hi], with the text "a value in [lo, hi]".
void require_in_range(const std::string& prefix, std::string_view name, double got, double lo,
                      double hi);

}  // namespace nerp
