format: ident-columns/1
header: false
columns:
  t: 1
  q1: 2
  q2: 3
  dq1: 4
  dq2: 2
  i1: 6
  i2: 7
