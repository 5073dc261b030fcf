"""The report's engines and case groups (:mod:`.course`, :mod:`.case`), in a module of no
imports: the CLI's parser takes them without loading the studies (numpy, the analysis)."""

ENGINES = ('graph', 'inprocess')
GROUPS = ('exercise', 'handling', 'drag', 'iso4138')
# The course's three studies; iso4138 (1,200 s of sim time, about three times the rest through
# the graph) only when asked for with --only.
DEFAULT_GROUPS = ('exercise', 'handling', 'drag')
