"""TOSSIM 2's radio (docs/tossim2.md): the gain table, CPM noise and capture (:mod:`~motesim.radio.tossim2.gain`,
:mod:`~motesim.radio.tossim2.noise`, :mod:`~motesim.radio.tossim2.lqi`), its packet accessors
(:mod:`~motesim.radio.tossim2.packet`), LinkLayerModel's topologies (:mod:`~motesim.radio.tossim2.linkgain`) and
the data files TinyOS 2 ships (:mod:`~motesim.radio.tossim2.shipped`)."""
