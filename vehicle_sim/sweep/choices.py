"""The sweep's engines and their defaults, in a module of no imports (the CLI's choices).

Each engine is a module with ``run_block(block) -> list of rows`` (:mod:`.engines`), imported
when a worker runs its first block: ``batch`` needs ``vehicle_sim.physics.batch`` only then.
"""

ENGINES = {
    'inprocess': 'vehicle_sim.sweep.inprocess_engine',
    'batch': 'vehicle_sim.sweep.batch_engine',
    'graph': 'vehicle_sim.sweep.graph_engine',
}
DEFAULT_ENGINE = 'inprocess'
# Cases per Dask task. Fixed, so the blocks (and a batch's arrays) are the same whatever the
# number of workers; the batch engine steps a block's cases together.
BLOCK_CASES = {'inprocess': 4, 'batch': 50, 'graph': 1}
FIGURES_MODULE = 'vehicle_sim.sweep.figures'  # the summary page's figures (matplotlib)
RESULTS_FILE = 'results.parquet'
SUMMARY_FILE = 'summary.html'


def worker_modules(engine: str) -> list[str]:
    """What the embedded cluster's workers import before they start (their fork server does):
    the engine's module and the summary page's figures' (:data:`FIGURES_MODULE`)."""
    return [ENGINES[engine], FIGURES_MODULE]
