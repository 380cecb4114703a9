#include "core/device/access_hint.hpp"

#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <vector>

#include <fmt/format.h>

namespace timerig {

namespace {
std::string user_name(uid_t uid) {
  const passwd* p = ::getpwuid(uid);
  return p != nullptr ? p->pw_name : std::to_string(uid);
}
std::string group_name(gid_t gid) {
  const group* g = ::getgrgid(gid);
  return g != nullptr ? g->gr_name : std::to_string(gid);
}
bool in_group(gid_t gid) {
  if (::getegid() == gid) {
    return true;
  }
  const int n = ::getgroups(0, nullptr);
  std::vector<gid_t> groups(static_cast<std::size_t>(std::max(n, 0)));
  if (n > 0 && ::getgroups(n, groups.data()) == n) {
    return std::find(groups.begin(), groups.end(), gid) != groups.end();
  }
  return false;
}
}  // namespace

std::string device_access_hint(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return {};
  }
  std::string hint = fmt::format("owned by {}:{}, mode {:04o}", user_name(st.st_uid), group_name(st.st_gid),
                                 static_cast<unsigned>(st.st_mode & 07777));
  if (::geteuid() != st.st_uid) {
    hint += in_group(st.st_gid) ? fmt::format("; this user is in group {}", group_name(st.st_gid))
                                : fmt::format("; this user is not in group {}", group_name(st.st_gid));
  }
  return hint;
}

}  // namespace timerig
