"""Tests of mannhil_plant that need no Rust controller: ``cd plant/python && python -m unittest``."""
