"""The launcher's defaults that the CLI's options show, in a module of no imports: the parser
takes them without loading the launcher (YAML, the parameters, numpy)."""

LIVE_VEHICLE = 'ex4_car'  # the live graph's vehicle unless told
# Where `run` records: in the chassis' process (measured: benchmarks/bench_recording.py) or a
# recorder process of its own.
RECORDERS = ('hosted', 'piped', 'process')
DEFAULT_RECORDER = 'hosted'
