#include "mpm/parallel/grid_reduction.hpp"

#include <bit>
#include <stdexcept>
#include <string>

namespace talus::mpm::parallel {

ActiveNodeReducer::ActiveNodeReducer(MPI_Comm comm, std::size_t nodes, std::vector<NodeBlock> layout)
    : comm_(comm), nodes_(nodes), layout_(std::move(layout)), mask_((nodes + 63) / 64), mask_sum_((nodes + 63) / 64) {
  active_.reserve(nodes);
}

void ActiveNodeReducer::sum(std::span<double> values, std::size_t first) {
  int size = 1;
  MPI_Comm_size(comm_, &size);
  if (size == 1) return;  // serial: the local arrays are the sums

  // The blocks covered by [first, first + values.size()).
  std::size_t begin_block = layout_.size(), end_block = layout_.size();
  for (std::size_t b = 0; b < layout_.size(); ++b) {
    if (layout_[b].offset == first) begin_block = b;
    const std::size_t end = layout_[b].offset + nodes_ * static_cast<std::size_t>(layout_[b].components);
    if (end == first + values.size()) end_block = b + 1;
  }
  if (begin_block >= layout_.size() || end_block > layout_.size() || end_block <= begin_block)
    throw std::logic_error("ActiveNodeReducer::sum: span [" + std::to_string(first) + ", +" +
                           std::to_string(values.size()) + ") is not a run of whole node blocks");

  // (1) local activity: a node is active when any of its values in the span is nonzero.
  std::fill(mask_.begin(), mask_.end(), 0);
  for (std::size_t b = begin_block; b < end_block; ++b) {
    const double* block = values.data() + (layout_[b].offset - first);
    const int c = layout_[b].components;
    for (std::size_t n = 0; n < nodes_; ++n)
      for (int k = 0; k < c; ++k)
        if (block[n * c + k] != 0.0) {
          mask_[n / 64] |= std::uint64_t{1} << (n % 64);
          break;
        }
  }
  MPI_Allreduce(mask_.data(), mask_sum_.data(), static_cast<int>(mask_.size()), MPI_UINT64_T, MPI_BOR, comm_);
  active_.clear();
  for (std::size_t w = 0; w < mask_sum_.size(); ++w)
    for (std::uint64_t bits = mask_sum_[w]; bits != 0; bits &= bits - 1)
      active_.push_back(static_cast<std::uint32_t>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));

  // (2) pack, (3) reduce, (4) unpack, block by block in layout order.
  std::size_t per_node = 0;
  for (std::size_t b = begin_block; b < end_block; ++b) per_node += static_cast<std::size_t>(layout_[b].components);
  packed_.resize(active_.size() * per_node);
  std::size_t at = 0;
  for (std::size_t b = begin_block; b < end_block; ++b) {
    const double* block = values.data() + (layout_[b].offset - first);
    const int c = layout_[b].components;
    for (std::uint32_t n : active_)
      for (int k = 0; k < c; ++k) packed_[at++] = block[static_cast<std::size_t>(n) * c + k];
  }
  // Open MPI's allreduce algorithms hand every rank the same bits, so the replicated
  // grids stay identical; the sum order over ranks is fixed for a given rank count.
  MPI_Allreduce(MPI_IN_PLACE, packed_.data(), static_cast<int>(packed_.size()), MPI_DOUBLE, MPI_SUM, comm_);
  at = 0;
  for (std::size_t b = begin_block; b < end_block; ++b) {
    double* block = values.data() + (layout_[b].offset - first);
    const int c = layout_[b].components;
    for (std::uint32_t n : active_)
      for (int k = 0; k < c; ++k) block[static_cast<std::size_t>(n) * c + k] = packed_[at++];
  }
}

}  // namespace talus::mpm::parallel
