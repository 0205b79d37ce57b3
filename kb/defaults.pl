% What `midca run` and `midca console` run when no --domain is given.
default_domain(arsonist).
