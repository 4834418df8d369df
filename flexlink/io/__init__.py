"""Layer 6, files: study files and decks (adapters' layer; room left for the rotor studies).

Imports the layers below only.
"""
