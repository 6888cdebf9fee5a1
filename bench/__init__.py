"""The benchmarks and studies that measure Whitted and write their figures into docs/, one
folder per study; common/ holds the helpers more than one study uses."""
