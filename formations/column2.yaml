# A leader and two followers trained as a column (docs/formations.md): the paper's whole chain with three agents, to compare with the zero-shot column.
formation:
  followers: 2
experts:
  seeds: [0]                 # one expert replicate (the nominal study has ten): time
runs:
  seeds: [1, 2, 3, 4, 5]     # five seeds per method (the nominal study has ten): time
columns:
  followers: [2]             # the trained column evaluated as the zero-shot one of the same length
