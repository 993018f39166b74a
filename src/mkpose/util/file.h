// Output files that report a write the disk refused (full, or over a file
// size limit): InputError naming the file, so mkpose exits 1 instead of
// leaving a short table behind as if it were whole.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "mkpose/util/error.h"

namespace mkpose {

// Opens `file` for writing (binary, truncated); throws when it cannot be created.
inline std::ofstream OpenOut(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(file, "cannot be created");
  return out;
}

// After writing to an open stream: throws when a write failed.
inline void CheckWritten(const std::ofstream& out, const std::filesystem::path& file) {
  if (out.is_open() && !out) throw InputError(file, "could not be written");
}

// Closes an open stream, flushing its last buffered bytes, which may fail too.
inline void CloseChecked(std::ofstream& out, const std::filesystem::path& file) {
  if (!out.is_open()) return;
  out.close();
  if (!out) throw InputError(file, "could not be written");
}

// Writes `text` to `file` whole, or throws.
inline void WriteText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out = OpenOut(file);
  out << text;
  CloseChecked(out, file);
}

}  // namespace mkpose
