#include "soil_dem/contact/role_registry.h"

namespace soil_dem::contact {

std::vector<RoleRow> role_rows() {
  std::vector<RoleRow> rows;
  Registry::for_each([&](auto tag) {
    using Role = typename decltype(tag)::type;
    rows.push_back({Role::kKind, Role::kName, Role::kHistory});
  });
  return rows;
}

const char* role_kind_name(RoleKind kind) {
  switch (kind) {
    case RoleKind::normal: return "normal";
    case RoleKind::damping: return "damping";
    case RoleKind::tangential: return "tangential";
    case RoleKind::rolling: return "rolling";
    case RoleKind::cohesion: return "cohesion";
    case RoleKind::bond: return "bond";
  }
  return "?";
}

}  // namespace soil_dem::contact
