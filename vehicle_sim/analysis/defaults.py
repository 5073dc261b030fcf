"""The analysis defaults that the CLI's options show, in a module of no imports: the parser
takes them without loading the analysis (numpy, the bag readers)."""

DEFAULT_WHEELBASE_M = 3.0  # the exercise vehicle: analyse's wheelbase for a run without one
