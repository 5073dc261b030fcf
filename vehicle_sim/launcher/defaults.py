"""The launcher's defaults that the CLI's options show, in a module of no imports: the parser
takes them without loading the launcher (YAML, the parameters, numpy)."""

LIVE_VEHICLE = 'ex4_car'  # the live graph's vehicle unless told
# Where `run` records: a recorder process the chassis feeds through a pipe (the default, by
# measurement: benchmarks/bench_recording.py), hosted in the chassis' process, or a recorder
# process of its own reading DDS.
RECORDERS = ('hosted', 'piped', 'process')
DEFAULT_RECORDER = 'piped'
