# Tests of lib/cloud, one binary per source file.
