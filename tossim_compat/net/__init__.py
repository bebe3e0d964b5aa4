"""Tython's Java package names (``net.tinyos.sim.event`` ...), for scripts that import them."""
