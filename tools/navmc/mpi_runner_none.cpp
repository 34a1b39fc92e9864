// navmc run --mpi in a build without MPI (mpi_runner.hpp): refused, naming what to install.
#include "core/error.hpp"
#include "mpi_runner.hpp"

namespace navmc::cli {

bool mpi_available() { return false; }

MpiOutcome run_campaign_mpi(const engine::Campaign&, const engine::RunnerOptions&) {
  throw ConfigError("--mpi", "on", "this navmc was built without MPI: install libopenmpi-dev and openmpi-bin "
                                   "(tools/setup does) and build again");
}

}  // namespace navmc::cli
