"""Many scenarios, metrics only: batches, sweeps and Monte Carlo in the core's lanes
(``study``), the controllers' Monte Carlo comparison (``montecarlo``) and the fault study
(``faultstudy``)."""
