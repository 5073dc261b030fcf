"""The MCAP chunk compressions a bag can be written with, by name, in a module of no imports:
the CLI's parser takes them without loading mcap (:mod:`.mcap_writer` maps them to mcap's)."""

COMPRESSION_NAMES = ('zstd', 'lz4', 'none')
