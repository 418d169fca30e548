"""Serial protocols (MightyZap, Robotous RFT) and their emulators. Never imports app/."""
