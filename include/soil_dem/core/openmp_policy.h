// How the engine's OpenMP threads wait at the end of a parallel region. libgomp's default spins
// for a while before sleeping; on a machine shared with other busy processes (the normal case on
// a robot's computer: controllers, rviz, rosbag) a spinning thread holds a core that a thread of
// the same step needs, and every barrier waits for a descheduled thread. Measured on the 2-core
// machine with a competing load (docs/speed.md): the settle bench at 2 threads ran 6.7x slower
// than at 1 thread with the default policy, and as fast as 1 thread with the passive one.
#pragma once

namespace soil_dem {

// The runtime reads OMP_WAIT_POLICY when it loads, before main(): when the user has set neither
// OMP_WAIT_POLICY nor GOMP_SPINCOUNT, this sets OMP_WAIT_POLICY=passive and executes the program
// again in place (same process id, same arguments); it returns when a policy was set already, or
// when the re-execution is impossible (then the run goes on with the runtime's default).
void use_passive_openmp_wait(char** argv);

}  // namespace soil_dem
