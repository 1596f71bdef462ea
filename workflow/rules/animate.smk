# Animations: one run file -> a GIF (`ringbuckle animate`), one rule per entry of
# ringbuckle.pipeline.ANIMATION_RULES. Frames are drawn one at a time, so memory
# stays flat whatever the length of the run.

for _anim in pipeline.ANIMATION_RULES:

    rule:
        name:
            _anim.rule
        input:
            run=LAYOUT.run(pipeline.animation_run(GROUPS, _anim)),
        output:
            gif=report(LAYOUT.animation(_anim.stem), caption=f"../report/{_anim.stem}.rst", category="Animations"),
        group:
            "post"
        conda:
            ENV
        log:
            LAYOUT.log(_anim.rule),
        benchmark:
            LAYOUT.benchmark(_anim.rule),
        priority: PRIORITY[_anim.rule]
        params:
            options=list(_anim.options),
        shell:
            "ringbuckle animate {input.run} -o {output.gif} --quiet {params.options} 2> {log}"
