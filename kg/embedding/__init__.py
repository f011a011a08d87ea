"""Graph embeddings of the knowledge base (paper, section 5).

* :mod:`~kg.embedding.line_bfs`: LINE over breadth-first neighbourhoods, with negative
  sampling; used for entity alignment (Euclidean distance under a threshold) and as the
  initial values of TransE for link prediction.
"""
