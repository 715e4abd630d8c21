model:
  m_q: 1.0
  m_q: 2.0
sim: {dt: "0.01"}
