"""Helpers shared by the test files: paths, synthetic inputs, small builders. Nothing here is a test,
and no test file imports another test file; what two files share lives here."""
