#include "server/ui_assets.h"

namespace edwards::server {

const UiAsset* find_ui_asset(std::string_view path) {
  for (const UiAsset& asset : ui_assets()) {
    if (asset.path == path) return &asset;
  }
  return nullptr;
}

}  // namespace edwards::server
