"""One module per `bench` command: each parses its arguments, calls the library and prints."""
