// The calling thread's scheduling priority (Linux: the nice value is per thread and inherited by
// the threads it creates). The Studio's prediction worker lowers its own so that the viewport,
// whose frames the user sees, wins the cores while futures are computed.
#pragma once

namespace mojo::engine {

// Adds `increment` (1..19) to the calling thread's nice value; false where it cannot (the
// thread keeps its priority, which is harmless).
bool lowerThreadPriority(int increment);

}  // namespace mojo::engine
