# Tests of lib/core, one binary per source file.
