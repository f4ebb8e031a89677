<robot name="lonely"><link name="base"/></robot>
