// Data-parallel training across processes with LibTorch's c10d: a TCPStore rendezvous (rank 0
// serves it at the master address) and a Gloo process group over TCP. Every process holds the
// whole model, computes the loss of its share of each global batch (BatchShard), and the
// gradients are summed over the processes before every identical optimiser step, so N processes
// train the same model as one process at the same global batch (within float rounding).
// LibTorch-only header (model/ and tests).
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::model {

// This process's share of a global batch, for the losses (cvae.h, dlow.h): its terms are
// scaled so that the shares' terms add up to the global batch's, and `sum` adds values over
// the processes (empty: a single process, nothing to add).
struct BatchShard {
  double fraction = 1.0;    // local windows / global windows (0: this process has none)
  double global_batch = 0;  // the global batch size (0: the local batch is all of it)
  std::function<void(std::vector<double>*)> sum;
};

class ProcessGroup {
 public:
  // Joins (rank 0: serves) the group at master "HOST:PORT"; waits up to `timeout` for all.
  static engine::Expected<std::unique_ptr<ProcessGroup>> join(const std::string& master, int rank,
                                                              int size,
                                                              std::chrono::seconds timeout);
  ~ProcessGroup();
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Element-wise sum over the processes, in place (a contiguous float or double CPU tensor).
  void sum(torch::Tensor* t);
  void sum(std::vector<double>* values);
  // Every process gets rank 0's values of these tensors (in place).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  void barrier();

 private:
  ProcessGroup() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, size_ = 1;
};

// "HOST:PORT" -> host and port; an error naming the text otherwise.
engine::Expected<std::pair<std::string, int>> parseMasterAddress(const std::string& text);

}  // namespace mojo::model
