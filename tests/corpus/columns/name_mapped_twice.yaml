format: ident-columns/1
columns:
  t: Zeit
  q1: Position1
  q2: Position2
  dq1: "Geschw°1"
  dq2: "Geschw°2"
  i1: Strom1
  i2: Position1
