# Two commands do everything on a fresh machine (see README):
#   make book   install the locked environment, then build the executed book (_build/html)
#   make test   install the locked environment, run the tests and the strict executed build
.PHONY: book test draft lock lab reproduce pdf clean
book:
	bash tools/book.sh
test:
	bash tools/test.sh
draft:
	bash tools/book.sh --draft
lock:
	bash tools/lock.sh
lab:
	bash tools/lab.sh
pdf:
	bash tools/pdf.sh
reproduce:
	bash tools/setup-env.sh && .venv/bin/python -m replication reproduce --out out
clean:
	rm -rf _build out .cache
