#include "core/field_check.h"

#include <sstream>

#include "core/error.h"

namespace nerp {

void require_field(bool ok, const std::string& prefix, std::string_view name, double got,
                   std::string_view expected) {
  if (ok) return;
  std::ostringstream s;
  s << prefix << name << ": expected " << expected << ", got " << got;
  throw Error(s.str());
}

void require_in_range(const std::string& prefix, std::string_view name, double got, double lo,
                      double hi) {
  if (got >= lo && got <= hi) return;
  std::ostringstream range;
  range << "a value in [" << lo << ", " << hi << "]";
  require_field(false, prefix, name, got, range.str());
}

}  // namespace nerp
