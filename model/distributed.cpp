#include "model/distributed.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

namespace mojo::model {

using engine::Error;

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

engine::Expected<std::pair<std::string, int>> parseMasterAddress(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size())
    return Error("master address '" + text + "': expected HOST:PORT, e.g. 127.0.0.1:29500");
  int port = 0;
  for (std::size_t i = colon + 1; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9' || port > 65535)
      return Error("master address '" + text + "': the port must be a number 1 to 65535");
    port = port * 10 + (text[i] - '0');
  }
  if (port < 1 || port > 65535)
    return Error("master address '" + text + "': the port must be 1 to 65535");
  return std::make_pair(text.substr(0, colon), port);
}

engine::Expected<std::unique_ptr<ProcessGroup>> ProcessGroup::join(const std::string& master,
                                                                   int rank, int size,
                                                                   std::chrono::seconds timeout) {
  if (size < 1 || rank < 0 || rank >= size)
    return Error("process group: rank " + std::to_string(rank) + " of " + std::to_string(size) +
                 " (expected 0 <= rank < world size)");
  MOJO_ASSIGN_OR_RETURN(auto address, parseMasterAddress(master));
  std::unique_ptr<ProcessGroup> g(new ProcessGroup());
  g->impl_ = std::make_unique<Impl>();
  g->rank_ = rank, g->size_ = size;
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(address.second);
    so.isServer = rank == 0;
    so.numWorkers = size;
    so.waitWorkers = true;
    so.timeout = timeout;
    g->impl_->store = c10::make_intrusive<c10d::TCPStore>(address.first, so);
    auto options = c10d::ProcessGroupGloo::Options::create();
    options->timeout = timeout;
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(
        address.first == "localhost" ? "127.0.0.1" : address.first));
    g->impl_->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(g->impl_->store, rank, size, options);
  } catch (const std::exception& e) {
    return Error("process group at " + master + " (rank " + std::to_string(rank) + " of " +
                 std::to_string(size) + "): " + e.what());
  }
  return g;
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::sum(torch::Tensor* t) {
  if (size_ == 1) return;
  std::vector<at::Tensor> v = {*t};
  impl_->group->allreduce(v)->wait();
}

void ProcessGroup::sum(std::vector<double>* values) {
  if (size_ == 1 || values->empty()) return;
  auto t = torch::from_blob(values->data(), {static_cast<long>(values->size())}, torch::kFloat64)
               .clone();
  sum(&t);
  for (std::size_t i = 0; i < values->size(); ++i) (*values)[i] = t[i].item<double>();
}

void ProcessGroup::broadcast(const std::vector<torch::Tensor>& tensors) {
  if (size_ == 1) return;
  torch::NoGradGuard no_grad;
  for (const auto& t : tensors) {
    std::vector<at::Tensor> v = {t.detach()};
    impl_->group->broadcast(v)->wait();
  }
}

void ProcessGroup::barrier() {
  if (size_ > 1) impl_->group->barrier()->wait();
}

}  // namespace mojo::model
