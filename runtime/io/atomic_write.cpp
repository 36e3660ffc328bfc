#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <system_error>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo {

void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::filesystem::path target(path);
  // The process id in the name: two processes writing one file (a shard run twice at once) never
  // write into each other's partial file.
  const std::filesystem::path partial =
      target.parent_path() / (".partial." + std::to_string(::getpid()) + "." + target.filename().string());
  std::error_code ec;
  try {
    write(partial.string());
  } catch (const Error& e) {
    std::filesystem::remove(partial, ec);  // a failed write leaves nothing behind
    // The message names the file the caller asked for, not the hidden one.
    std::string message = e.what();
    for (size_t at; (at = message.find(partial.string())) != std::string::npos;)
      message.replace(at, partial.string().size(), path);
    throw Error(e.kind(), message);
  } catch (...) {
    std::filesystem::remove(partial, ec);
    throw;
  }
  std::filesystem::rename(partial, target, ec);
  if (ec) throw Error(ErrorKind::Io, "cannot move '" + partial.string() + "' to '" + path + "': " + ec.message());
}

void writeTextAtomically(const std::string& path, const std::string& text) {
  writeAtomically(path, [&](const std::string& partial) {
    std::ofstream f(partial, std::ios::trunc);
    f << text;
    if (!f) throw Error(ErrorKind::Io, "cannot write '" + partial + "'");
  });
}

}  // namespace cogstereo
