// Starting external programs (ffmpeg) safely: an argument vector handed to posix_spawn, never a
// shell, so quotes, semicolons and spaces in paths are just characters of the path.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

// The full path of `program` found on PATH, or "" when it is not there (or not executable).
std::string findProgram(const std::string& program);

// Runs argv[0] (searched on PATH) with the arguments argv[1..], waits for it and returns its exit
// status (128 + N when killed by signal N). Its standard output and error go to `output` when
// given (at most the last 64 KiB), else to /dev/null. An error when it cannot be started.
Expected<int> runProgram(const std::vector<std::string>& argv, std::string* output = nullptr);

}  // namespace mojo::engine
