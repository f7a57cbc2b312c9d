# The task layer (issue 15): a manipulation task of many objects (sort, arrange, separate) turned
# into a sequence of steps — droplet routes round everything, pushes, sweeps — run by the
# controllers below it, watched and re-planned; and the outcome a run reports of it.
ferro_library(ferro_tasks)
target_link_libraries(ferro_tasks PUBLIC ferro_model ferro_control ferro_mpc PRIVATE fmt::fmt)
