"""Radio models: messages, link models, the media and the MACs (see docs/radio.md)."""
