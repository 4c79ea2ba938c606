from ga_nas.cli import main

main()
