"""isph — Incompressible SPH for dynamic capillary flows.

Implements Nair & Pöschel, "Dynamic capillary phenomena using Incompressible SPH",
Chem. Eng. Sci. 176 (2018): projection ISPH with the Nair–Tomar semi-analytic
free-surface Dirichlet model and a pairwise cosine force for surface tension and wetting.
All quantities are SI unless a docstring says otherwise.
"""

__version__ = "0.1.0"
