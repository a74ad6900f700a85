// Reopening a text output at the length it had at a checkpoint (internal to src/engine/io): the
// rows written after the checkpoint are cut, so a resumed run appends where the checkpoint stood.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "soil_dem/core/types.h"

namespace soil_dem::io {

inline std::FILE* reopen_at(const std::string& path, long long bytes, const char* what) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(path + ": cannot resume the " + what + ": " + ec.message());
  if (bytes < 0 || static_cast<unsigned long long>(bytes) > size)
    throw Error(path + ": cannot resume the " + what + ": the checkpoint has it at " + std::to_string(bytes) +
                " bytes, the file holds " + std::to_string(size) + " (was it replaced or cut?)");
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(bytes), ec);
  if (ec) throw Error(path + ": cannot resume the " + what + ": " + ec.message());
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw Error(path + ": cannot reopen the " + what + ": " + std::strerror(errno));
  return f;
}

// Bytes written so far (the file is flushed after every row).
inline long long written_bytes(std::FILE* f) { return f ? static_cast<long long>(std::ftell(f)) : -1; }

}  // namespace soil_dem::io
