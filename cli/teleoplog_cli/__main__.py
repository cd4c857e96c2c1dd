from teleoplog_cli.main import main

main()
