model:
  m_q: [1
