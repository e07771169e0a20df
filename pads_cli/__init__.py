"""pads_cli: the ``pads`` command, study files and the study database."""
