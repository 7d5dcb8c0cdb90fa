#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace edwards::server {

// A file of server/ui/, compiled into edwardsd by server/embed_ui.cmake.
struct UiAsset {
  const char* path;          // "/ui/" + its path under server/ui/
  const char* content_type;  // from its extension
  const char* etag;          // quoted: part of the file's SHA-256
  const unsigned char* data;
  std::size_t size;

  std::string_view body() const { return {reinterpret_cast<const char*>(data), size}; }
};

// Every asset, sorted by path (the generated ui_assets_data.cpp).
std::span<const UiAsset> ui_assets();
// The asset at this URL path, or null.
const UiAsset* find_ui_asset(std::string_view path);

}  // namespace edwards::server
