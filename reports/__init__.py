"""Reports for an engineer: scripts that print the figures behind the statistical and JSBSim
tests, case by case (``python -m reports.<name>``). They use the tests' flights and
references (``tests/``); no test imports them."""
