# The run's headline numbers in one table (results/tables/headline.csv), first in the report.


rule tabulate_headline_numbers:
    message:
        "Headline numbers of the run, with units and source files"
    input:
        summaries=headline_inputs(),
    output:
        table=report(RESULTS + "/tables/headline.csv", caption="../report/headline.rst",
                     category="1 Headline numbers"),
        record=RESULTS + "/tables/headline.yaml",
    params:
        results=RESULTS,
        code=script_code("tabulate_headline_numbers.py"),
    log:
        RESULTS + "/logs/tabulate_headline_numbers.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/tabulate_headline_numbers.py"
