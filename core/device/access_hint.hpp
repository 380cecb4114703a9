#pragma once
// What a bench engineer needs to know when a device node refuses to open: who owns it, its mode,
// and whether this user is in its group, so the error says what to change rather than "Permission
// denied".

#include <string>

namespace timerig {

/// "owned by root:dialout, mode 0660; this user is not in group dialout". Empty when `path`
/// cannot be examined.
std::string device_access_hint(const std::string& path);

}  // namespace timerig
