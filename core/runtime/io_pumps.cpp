#include "core/runtime/io_pumps.hpp"

#include <algorithm>
#include <utility>

namespace timerig {

struct IoPumps::Registration::Table {
  struct Entry {
    std::uint64_t id;
    Pump pump;
    bool removed = false;
  };
  std::uint64_t next_id = 1;
  std::vector<std::shared_ptr<Entry>> entries;
};

IoPumps::Registration::Registration(Registration&& other) noexcept
    : table_(std::move(other.table_)), id_(std::exchange(other.id_, 0)) {}

IoPumps::Registration& IoPumps::Registration::operator=(Registration&& other) noexcept {
  if (this != &other) {
    reset();
    table_ = std::move(other.table_);
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

void IoPumps::Registration::reset() {
  if (const auto table = table_.lock(); table && id_ != 0) {
    auto& entries = table->entries;
    const auto it = std::find_if(entries.begin(), entries.end(), [this](const auto& e) { return e->id == id_; });
    if (it != entries.end()) {
      (*it)->removed = true;
      entries.erase(it);
    }
  }
  table_.reset();
  id_ = 0;
}

IoPumps::IoPumps() : table_(std::make_shared<Registration::Table>()) {}

IoPumps::Registration IoPumps::add(Pump pump) {
  const std::uint64_t id = table_->next_id++;
  table_->entries.push_back(
      std::make_shared<Registration::Table::Entry>(Registration::Table::Entry{id, std::move(pump)}));
  return Registration(table_, id);
}

std::size_t IoPumps::size() const { return table_->entries.size(); }

bool IoPumps::run(Duration slice) {
  // A pump may open or close devices (add or remove pumps) while it runs: walk a snapshot, which
  // also keeps a pump that removes itself alive until it returns.
  const auto snapshot = table_->entries;
  if (snapshot.empty()) {
    return false;
  }
  const Duration share = slice / static_cast<std::int64_t>(snapshot.size());
  for (const auto& entry : snapshot) {
    if (!entry->removed) {
      entry->pump(share);
    }
  }
  return true;
}

}  // namespace timerig
