"""The paper's baselines (passivity, spectral), their figures, and ``compare`` of all three.

The submodules are not imported here, so that importing one does not load the others.
"""
