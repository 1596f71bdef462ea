"""Tools that work on a build's outputs rather than on runs: :mod:`~ringbuckle.tools.compare`
(do two result folders agree, column by column, within the tolerance each column declares in
``ringbuckle/columns.yaml``)."""
