# Tests of lib/estimate, one binary per source file.
