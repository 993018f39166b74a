// Private to io/*.cc: whole-file reads with a size bound, checked writes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace mkpose::internal {

// Why `file` cannot be read as a file: "file not found", "is a folder, not a
// file", or "is not a regular file" (a FIFO, a device, a link to nowhere or
// in a loop); empty when it is a regular file.
std::string NotARegularFile(const std::filesystem::path& file);
// Throws InputError with that reason unless `file` is a regular file.
void RequireRegularFile(const std::filesystem::path& file);
// Text from a file, quoted in a message: bytes that are not printable ASCII
// as \xNN (a NUL would end the message), cut after max_chars with "...".
std::string Printable(const std::string& text, size_t max_chars = 80);
// Throws InputError: missing file, larger than max_bytes, short read.
std::string ReadFileBytes(const std::filesystem::path& file, size_t max_bytes);
// Throws InputError when the file cannot be written completely.
void WriteFileBytes(const std::filesystem::path& file, const void* data, size_t size);

}  // namespace mkpose::internal
