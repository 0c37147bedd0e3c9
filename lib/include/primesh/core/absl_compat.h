// Debian's Abseil is built with its own absl::string_view (ABSL_OPTION_USE_STD_STRING_VIEW 0),
// which does not convert from std::string_view. primesh's interfaces use std::string_view; this
// bridges the two where a std::string_view meets an Abseil function.
//
//   return absl::InvalidArgumentError(absl::StrCat("field '", Absl(name), "' is unknown"));
#ifndef PRIMESH_CORE_ABSL_COMPAT_H_
#define PRIMESH_CORE_ABSL_COMPAT_H_

#include <string_view>

#include "absl/strings/string_view.h"

namespace primesh {

inline absl::string_view Absl(std::string_view s) { return absl::string_view(s.data(), s.size()); }
inline std::string_view Std(absl::string_view s) { return std::string_view(s.data(), s.size()); }

}  // namespace primesh

#endif  // PRIMESH_CORE_ABSL_COMPAT_H_
