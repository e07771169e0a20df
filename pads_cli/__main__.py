from pads_cli.main import main

main()
