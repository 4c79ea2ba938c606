"""Genome <-> architecture (pure Python; no torch).

- :class:`Architecture`: the network, the noun shared with the models and the trainers.
- :class:`Genome`: an immutable bitstring.
- :class:`GenomeLayout`: the fields of the bitstring (thesis Table 4.2), ``decode``/``encode``,
  canonical keys, random genomes. The mapping rules are in :mod:`ga_nas.encoding.layout`.
"""

from ga_nas.encoding.architecture import ACTIVATIONS, Architecture, ArchitectureError
from ga_nas.encoding.genome import Genome
from ga_nas.encoding.layout import GenomeField, GenomeLayout, bits_for

__all__ = ["ACTIVATIONS", "Architecture", "ArchitectureError", "Genome", "GenomeField", "GenomeLayout", "bits_for"]
