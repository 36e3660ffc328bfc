#pragma once
// The models a runner keeps compiled, one per image size, most recently used first: a model is
// compiled for one size, and compiling costs seconds, so a size seen before is reused.
#include <functional>
#include <list>
#include <memory>

namespace cogstereo::detail {

template <class Model>
class CompiledSizes {
 public:
  explicit CompiledSizes(int capacity) : capacity_(capacity) {}

  // The model for height x width; make() compiles it when it is not kept. The least recently
  // used models are freed before make() runs, so their device memory is available to it.
  Model& get(int height, int width, const std::function<std::unique_ptr<Model>()>& make) {
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->height == height && it->width == width) {
        entries_.splice(entries_.begin(), entries_, it);
        return *entries_.front().model;
      }
    while (static_cast<int>(entries_.size()) >= capacity_) entries_.pop_back();
    entries_.push_front({height, width, make()});
    return *entries_.front().model;
  }
  int size() const { return static_cast<int>(entries_.size()); }

 private:
  struct Entry {
    int height, width;
    std::unique_ptr<Model> model;
  };
  std::list<Entry> entries_;
  int capacity_;
};

}  // namespace cogstereo::detail
