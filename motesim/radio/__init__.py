"""The radio: link models, media, MACs and profiles (docs/radio.md).

* link models (who hears whom, at what bit-error rate): :mod:`~motesim.radio.channel` (TOSSIM 1.x's empirical
  model, the unit disk), :mod:`~motesim.radio.cc2420`, :mod:`~motesim.radio.lossychannel` (``.nss`` files, read by
  :mod:`~motesim.radio.nss`, written by :mod:`~motesim.radio.lossybuilder`); :mod:`~motesim.radio.models` names them;
  effects added to any of them (``channel.add_effect``): :mod:`~motesim.radio.obstruction` (walls cut links);
* the medium (frames in flight, collisions, bit errors): :mod:`~motesim.radio.medium`;
* MACs, one per mote: :mod:`~motesim.radio.csma` (what they share), :mod:`~motesim.radio.csma_radio`,
  :mod:`~motesim.radio.mica` (TOSSIM 1.x's mica stack); timing and coding: :mod:`~motesim.radio.profiles`;
* the seam between them: :mod:`~motesim.radio.contract`; frames: :mod:`~motesim.radio.message`;
* TOSSIM 2's gain radio, noise, LQI and LinkLayerModel: :mod:`motesim.radio.tossim2`.

Nothing is imported here: each module is imported by its own name.
"""
