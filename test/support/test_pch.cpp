// The donor of the tests' precompiled header (test_pch.hpp): a target built with exactly the
// tests' flags, so that GCC accepts its header in theirs.
