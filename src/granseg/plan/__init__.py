"""What the workflow builds, from the configuration alone: run tables, target lists and the
input lists and params of the rules, as plain data (workflow/rules/*.smk call these; the logic
is here so that it is tested).

Nothing here runs a job, and no workflow script imports this package: a change to the plan
never changes the code hash (:mod:`granseg.provenance`) of a job.
"""
