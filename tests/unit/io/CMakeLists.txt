# Tests of lib/io, one binary per source file.
