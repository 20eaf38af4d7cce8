// Runs the `mojo` binary from a test: exit code and the merged stdout/stderr.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mojo::test {

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs a shell command line (the binary's full path first).
inline Result runCommand(const std::string& command) {
  std::string cmd = command + " 2>&1";
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline Result run(const std::string& args) {
  return runCommand(std::string(MOJO_BINARY) + " " + args);
}

// The JSON of a tiny CVAE training run on `dataset` into `out` (one thread, 16 hidden units),
// with `extra` ("\"key\": value, ...") added.
inline std::string tinyTrainConfig(const std::string& dataset, const std::string& out, int epochs,
                                   const std::string& extra = "") {
  return "{\"dataset\": \"" + dataset + "\", \"epochs\": " + std::to_string(epochs) +
         ", \"batch\": 2, " + extra + (extra.empty() ? "" : ", ") +
         "\"threads\": 1, \"cvae\": {\"hidden\": 16, \"encoder_mlp\": [16], "
         "\"decoder_mlp\": [16]}, \"metrics_every\": 0, \"out\": \"" +
         out + "\"}";
}

}  // namespace mojo::test
