"""Code printers: subclasses of SymPy's printers, one per target language."""
