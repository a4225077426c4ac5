"""The control module: Motion, Sensors and Controller, and the move logic they use."""
