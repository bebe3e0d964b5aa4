"""Classic sensor-network protocols written in the rule language (docs/protocols.md), shipped as package data."""
