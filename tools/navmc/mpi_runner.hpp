#pragma once
// navmc run --mpi: one campaign across the ranks of an MPI job (mpirun -n R navmc run CAMPAIGN
// --mpi). Rank 0 opens the results (the segments folder's lock, the checks of --resume),
// hands out blocks of the runs still to do, smallest first, to whichever rank asks (its own
// runs included, on a second thread), and assembles the file when every rank has committed its
// last segment. Each rank runs its blocks on its own TBB threads and writes its own segments
// into the shared folder (engine/results.hpp); the file is the one a single process would
// write, bit for bit, for any number of ranks and any order the blocks were taken in. A rank
// that dies takes the job with it (MPI's default), leaving every committed segment: --resume,
// under MPI or on one machine, runs exactly the rest.
#include <functional>

#include "engine/campaign.hpp"
#include "engine/runner.hpp"

namespace navmc::cli {

/// False in a build without MPI (navmc run --mpi then refuses, naming what to install).
bool mpi_available();

struct MpiOutcome {
  bool coordinator = false;  ///< rank 0: it assembled the file and reports
  int ranks = 1;
  engine::CampaignOutcome outcome;  ///< rank 0: the campaign's (executed: by every rank)
};

/// Runs `campaign` as options say, across the job's ranks. `on_progress` is called on rank 0
/// only. Throws on rank 0 what run_campaign would (a refused output, a failed write); a rank
/// other than 0 that fails ends the job (MPI_Abort) after printing its error.
MpiOutcome run_campaign_mpi(const engine::Campaign& campaign, const engine::RunnerOptions& options);

}  // namespace navmc::cli
