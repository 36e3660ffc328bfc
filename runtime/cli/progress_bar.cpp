#include "cli/progress_bar.hpp"

#include <unistd.h>

namespace cogstereo::cli {

ProgressBar::ProgressBar(std::string label) : ProgressBar(std::move(label), stderr, isatty(STDERR_FILENO), 1.0) {}

ProgressBar::ProgressBar(std::string label, std::FILE* out, bool terminal, double delaySeconds)
    : label_(std::move(label)),
      out_(out),
      terminal_(terminal),
      delaySeconds_(delaySeconds),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fputc('\n', out_);
}

void ProgressBar::update(int done, int total) {
  if (!terminal_ || total <= 0) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < delaySeconds_) return;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(static_cast<long long>(kWidth) * done / total);
  const std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
  std::fprintf(out_, "\r%s [%s] %d/%d %.1f s", label_.c_str(), bar.c_str(), done, total, elapsed);
  std::fflush(out_);
  drawn_ = true;
}

}  // namespace cogstereo::cli
