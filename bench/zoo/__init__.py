"""The original agent-zoo policies (Bansal et al. 2018) ported to torch, read safely, and measured.

``layout`` splits a flat parameter vector into named tensors, ``policy`` runs them (and registers the
``zoo_mlp`` / ``zoo_lstm`` policy kinds), ``files`` reads the original pickles / ``.npy`` files and writes the
project's safe policy files, ``resolve`` turns ``zoo:<game>:v<N>[:<seat>]`` into a victim, ``fidelity``
measures how the agents play in the new MuJoCo port, and ``cli`` exposes ``bench zoo import|fidelity``.
"""
